<?xml version="1.0" encoding="UTF-8" ?>
<!-- Several hosts of a LAN: let Cyclone pick the interface (set NetworkInterface name or
     address here to choose one) and discover over multicast. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface autodetermine="true"/>
      </Interfaces>
      <AllowMulticast>true</AllowMulticast>
    </General>
    <Discovery>
      <!-- A writer killed with -9 is dropped by the others after at most this long (default
           10 s): an agent restarted after a crash may take over its id only then. -->
      <LeaseDuration>2 s</LeaseDuration>
    </Discovery>
  </Domain>
</CycloneDDS>
