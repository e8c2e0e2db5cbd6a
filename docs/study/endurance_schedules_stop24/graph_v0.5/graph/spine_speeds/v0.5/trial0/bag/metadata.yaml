rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  duration:
    nanoseconds: 35734586138
  starting_time:
    nanoseconds_since_epoch: 1797927442657931322
  message_count: 30005
  topics_with_message_count:
  - topic_metadata:
      name: /joint_states
      type: sensor_msgs/msg/JointState
      serialization_format: cdr
      offered_qos_profiles: "- history: keep_last\n  depth: 100\n  reliability: reliable\n\
        \  durability: volatile\n  deadline:\n    sec: 0\n    nsec: 0\n  lifespan:\n\
        \    sec: 0\n    nsec: 0\n  liveliness: automatic\n  liveliness_lease_duration:\n\
        \    sec: 0\n    nsec: 0\n  avoid_ros_namespace_conventions: false\n"
      type_description_hash: ''
    message_count: 6001
  - topic_metadata:
      name: /imu/data
      type: sensor_msgs/msg/Imu
      serialization_format: cdr
      offered_qos_profiles: "- history: keep_last\n  depth: 100\n  reliability: reliable\n\
        \  durability: volatile\n  deadline:\n    sec: 0\n    nsec: 0\n  lifespan:\n\
        \    sec: 0\n    nsec: 0\n  liveliness: automatic\n  liveliness_lease_duration:\n\
        \    sec: 0\n    nsec: 0\n  avoid_ros_namespace_conventions: false\n"
      type_description_hash: ''
    message_count: 6001
  - topic_metadata:
      name: /joint_commands
      type: sensor_msgs/msg/JointState
      serialization_format: cdr
      offered_qos_profiles: "- history: keep_last\n  depth: 100\n  reliability: reliable\n\
        \  durability: volatile\n  deadline:\n    sec: 0\n    nsec: 0\n  lifespan:\n\
        \    sec: 0\n    nsec: 0\n  liveliness: automatic\n  liveliness_lease_duration:\n\
        \    sec: 0\n    nsec: 0\n  avoid_ros_namespace_conventions: false\n"
      type_description_hash: ''
    message_count: 6001
  - topic_metadata:
      name: /odom
      type: nav_msgs/msg/Odometry
      serialization_format: cdr
      offered_qos_profiles: "- history: keep_last\n  depth: 100\n  reliability: reliable\n\
        \  durability: volatile\n  deadline:\n    sec: 0\n    nsec: 0\n  lifespan:\n\
        \    sec: 0\n    nsec: 0\n  liveliness: automatic\n  liveliness_lease_duration:\n\
        \    sec: 0\n    nsec: 0\n  avoid_ros_namespace_conventions: false\n"
      type_description_hash: ''
    message_count: 6001
  - topic_metadata:
      name: /clock
      type: rosgraph_msgs/msg/Clock
      serialization_format: cdr
      offered_qos_profiles: "- history: keep_last\n  depth: 100\n  reliability: reliable\n\
        \  durability: volatile\n  deadline:\n    sec: 0\n    nsec: 0\n  lifespan:\n\
        \    sec: 0\n    nsec: 0\n  liveliness: automatic\n  liveliness_lease_duration:\n\
        \    sec: 0\n    nsec: 0\n  avoid_ros_namespace_conventions: false\n"
      type_description_hash: ''
    message_count: 6001
  compression_format: ''
  compression_mode: ''
  relative_file_paths:
  - bag_0.mcap
  files:
  - path: bag_0.mcap
    starting_time:
      nanoseconds_since_epoch: 1797927442657931322
    duration:
      nanoseconds: 35734586138
    message_count: 30005
  custom_data: {}
  ros_distro: jazzy
