# The DDS bus over the vehicle's network, for a second computer (companion, logger) that
# reads the attitude and commands twinspind. On the twinspind computer: its config's dds:
# section is this one (config/twinspin.yaml keeps Cyclone on loopback). On the other
# computer: `twinspinctl --config vehicle-network.yaml ...` (a config with only dds: is
# complete for twinspinctl), with `interface` set to that computer's interface and the
# twinspinctl identity of dds-certs/ copied there (README, "Across the vehicle network").
dds:
  domain_id: 0                  # data topics (and the ROS 2 Imu: ROS_DOMAIN_ID of the ROS nodes that read it)
  command_domain_id: 1          # Command, CommandReply, GnssFix: never over shared memory, secured
  topic_prefix: twinspin/
  shared_memory: auto           # local subscribers over shared memory when RouDi runs; other computers always over UDP
  interface: eth0               # the vehicle-network interface of this computer (ip -br link)
  multicast: true               # discovery by multicast (239.255.0.1); a network without it: false and peers below
  peers: []                     # unicast discovery: the other computers' addresses, e.g. [192.168.10.2, 192.168.10.3]
  security:                     # DDS Security on the command domain: only certified peers command, across the network too
    enabled: true
    dir: dds-certs              # tools/make-dds-certs.sh DIR; relative to this file's directory
