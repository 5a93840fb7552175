# Work around exported interface targets that name include directories which do not exist.
#
# The ROS 2 Jazzy wheels on PyPI export targets such as
# `std_msgs::std_msgs__rosidl_generator_py` with the include directories of the machine that
# built the wheels (e.g. /opt/python/cp311-cp311/include/python3.11). CMake's generate step
# rejects an imported target that names a missing path, so `colcon build` fails.
#
# At the end of this directory's configuration, every imported target seen here gets the
# missing directories removed from its INTERFACE_INCLUDE_DIRECTORIES. On a regular ROS install
# every listed path exists, so nothing is removed and the build is unchanged.

function(vibrator_msgs_drop_missing_include_dirs)
  get_property(_targets DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}" PROPERTY IMPORTED_TARGETS)
  foreach(_target IN LISTS _targets)
    get_target_property(_dirs "${_target}" INTERFACE_INCLUDE_DIRECTORIES)
    if(NOT _dirs)
      continue()
    endif()
    set(_kept "")
    set(_dropped "")
    foreach(_dir IN LISTS _dirs)
      # Generator expressions cannot be checked at configure time: keep them.
      if(_dir MATCHES "^\\$<" OR EXISTS "${_dir}")
        list(APPEND _kept "${_dir}")
      else()
        list(APPEND _dropped "${_dir}")
      endif()
    endforeach()
    if(_dropped)
      message(STATUS "vibrator_msgs: ${_target}: ignoring missing include dirs: ${_dropped}")
      set_target_properties("${_target}" PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_kept}")
    endif()
  endforeach()
endfunction()

if(CMAKE_VERSION VERSION_GREATER_EQUAL "3.21")
  cmake_language(DEFER DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}"
    CALL vibrator_msgs_drop_missing_include_dirs)
endif()
