<?xml version="1.0" encoding="UTF-8" ?>
<!-- Loopback only: a fresh machine runs with no network set-up. Linux lo has no MULTICAST
     flag, so multicast is forced; without it Cyclone falls back to unicast discovery with a
     default of 9 participants per host. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo" multicast="true"/>
      </Interfaces>
      <AllowMulticast>true</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>200</MaxAutoParticipantIndex>
    </Discovery>
  </Domain>
</CycloneDDS>
