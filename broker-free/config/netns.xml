<?xml version="1.0" encoding="UTF-8" ?>
<!-- Inside the network namespaces of swap.sh --netns: each process has one interface, eth0,
     joined to the run's bridge; discovery over multicast there. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="eth0" multicast="true"/>
      </Interfaces>
      <AllowMulticast>true</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>200</MaxAutoParticipantIndex>
      <!-- As in loopback.xml: a writer killed with -9 is dropped after at most this long. -->
      <LeaseDuration>2 s</LeaseDuration>
    </Discovery>
  </Domain>
</CycloneDDS>
