<!-- Cyclone DDS for a program that subscribes to twinspind over shared memory: ONLY when
     RouDi runs (without it Cyclone 0.10.2 blocks 60 s in dds_create_participant and then
     aborts). Stop the program cleanly (dds_delete), never kill it mid-publish: RouDi can
     wedge. The same as the daemon's data domain with shared memory (daemon/bus/transport.cpp;
     tests/test_daemon_bus_transport.cpp checks that they agree).
     Use: CYCLONEDDS_URI=file:///etc/twinspin/cyclonedds-shm.xml -->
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
    <SharedMemory><Enable>true</Enable><LogLevel>warn</LogLevel></SharedMemory>
  </Domain>
</CycloneDDS>
