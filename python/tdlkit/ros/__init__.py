"""ROS 2 over Zenoh without ROS: robot description files, the CDR codec of the messages a
mobile robot exchanges, key expressions (zenoh-bridge-ros2dds and rmw_zenoh), and a Zenoh
transport. The executor does not drive robots through it yet (see docs/robots.md)."""
