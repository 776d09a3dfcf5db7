cmake_minimum_required(VERSION 3.21)  # IMPORTED_TARGETS, see cmake/fix_wheel_paths.cmake
project(rig_interfaces NONE)

# Built by setup.sh against the ROS 2 Jazzy PyPI wheels in the project's venv
# (CMAKE_PREFIX_PATH = CMAKE_INSTALL_PREFIX = the venv). Only the C and
# Python generators/type supports are needed by rclpy; the C++ ones come with
# rosidl_default_generators and are built too, which costs a few seconds.
enable_language(C CXX)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(action_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/SampleBlock.msg"
  "msg/KeyphasorEvents.msg"
  "msg/OrderTrack.msg"
  "msg/OrderTrackArray.msg"
  "msg/ScheduleState.msg"
  "srv/SetFaults.srv"
  "action/RunSchedule.action"
  DEPENDENCIES std_msgs action_msgs
)

# The wheels' CMake exports name the include paths of the machine they were
# built on; re-point them at this interpreter before CMake checks them.
include("${CMAKE_CURRENT_SOURCE_DIR}/cmake/fix_wheel_paths.cmake")
rig_fix_wheel_include_paths()

ament_export_dependencies(rosidl_default_runtime)
ament_package()
