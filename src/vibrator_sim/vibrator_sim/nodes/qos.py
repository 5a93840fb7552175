"""QoS profiles of the graph's topics, shared so that publishers and subscribers match."""
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

# Blocks of samples (drive, state, accelerometers, events): reliable, and deep enough that a
# subscriber busy for a second of a sim-time run loses nothing.
QOS_DATA = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                      reliability=ReliabilityPolicy.RELIABLE)
# Configuration-like messages a late joiner must still get (contact model, last QC).
QOS_LATCHED = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
