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
      <!-- A writer killed with -9 is dropped by the others after at most this long (default
           10 s): an agent restarted after a crash may take over its id only then. -->
      <LeaseDuration>2 s</LeaseDuration>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>200</MaxAutoParticipantIndex>
    </Discovery>
  </Domain>
</CycloneDDS>
