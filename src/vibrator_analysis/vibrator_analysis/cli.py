"""The ``vibrator-analysis`` command line: one sub-command per study or tool.

Each sub-command lives in its own module under :mod:`vibrator_analysis.commands`
and exposes ``add_arguments(parser)`` and ``run(args) -> int``. A module is
imported only when its command is chosen, so ``vibrator-analysis --help`` is fast.
"""
import argparse
import importlib
import sys

# command name -> (module, one-line help). Keep sorted.
COMMANDS = {
    'contact-study': ('vibrator_analysis.commands.contact_study',
                      'Table 2 contact study: (k, n) by FE and BEM, Fig. 7, sensitivities'),
    'free-vibration': ('vibrator_analysis.commands.free_vibration',
                       'Undamped free vibration versus initial displacement (paper Fig. 8)'),
    'reproduce': ('vibrator_analysis.commands.reproduce',
                  "Reproduce the paper's Figs. 8-18 for the exact and Taylor models"),
    'mcap-to-rrd': ('vibrator_analysis.commands.mcap_to_rrd',
                    'Convert a recorded bag (.mcap or bag directory) to a Rerun .rrd'),
    'mcap-recover': ('vibrator_analysis.commands.mcap_recover',
                     'Recover the complete chunks of a killed MCAP recording into a new bag'),
}


def build_parser(selected=None):
    """Return the parser; only the ``selected`` command's module is imported."""
    parser = argparse.ArgumentParser(
        prog='vibrator-analysis',
        description='Offline studies and tools for the vibroseis simulator.')
    sub = parser.add_subparsers(dest='command', metavar='COMMAND')
    sub.required = True
    for name, (module_name, help_text) in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        p.set_defaults(_module=module_name)
        if name == selected:
            importlib.import_module(module_name).add_arguments(p)
    return parser


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    selected = argv[0] if argv and argv[0] in COMMANDS else None
    args = build_parser(selected).parse_args(argv)
    return int(importlib.import_module(args._module).run(args) or 0)


if __name__ == '__main__':
    sys.exit(main())
