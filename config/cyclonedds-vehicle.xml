<!-- Cyclone DDS for a program on another computer of the vehicle network that subscribes to
     twinspind (a ROS 2 node, a logger): the vehicle-network interface, multicast discovery,
     as config/vehicle-network.yaml sets for the daemon. The interface comes from the
     environment (default eth0). Use:
       TWINSPIN_IFACE=eth0 CYCLONEDDS_URI=file:///etc/twinspin/cyclonedds-vehicle.xml PROGRAM
     Without multicast: AllowMulticast false and <Peers><Peer address="IP of twinspind"/></Peers>
     under Discovery. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces><NetworkInterface name="${TWINSPIN_IFACE:-eth0}"/></Interfaces>
      <AllowMulticast>true</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>20</MaxAutoParticipantIndex>
    </Discovery>
  </Domain>
</CycloneDDS>
