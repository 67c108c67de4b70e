<!-- Cyclone DDS for a program that subscribes to twinspind when no RouDi runs: UDP on
     loopback, unicast discovery (lo has no multicast). The same as the daemon's data domain
     without shared memory (daemon/bus/transport.cpp; tests/test_daemon_bus_transport.cpp checks
     that they agree). Use: CYCLONEDDS_URI=file:///etc/twinspin/cyclonedds-udp.xml -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces><NetworkInterface name="lo"/></Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>20</MaxAutoParticipantIndex>
      <Peers><Peer address="127.0.0.1"/></Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
