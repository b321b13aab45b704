<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS for a ground station (the cairn-station option dds-config, or CYCLONEDDS_URI=file://... for an
     rmw_cyclonedds_cpp ROS 2 station) talking to a secured cairnd (docs/DDS.md "Secured mode"): the same
     security plugins and tuning as cyclonedds-robot-secure.xml. Environment (Cyclone expands ${...}):
       CAIRN_DDS_KEYS       the tools/dds-keys output folder (required; absolute path)
       CAIRN_DDS_IDENTITY   this station's participant folder in it (default: operator)
       CAIRN_DDS_INTERFACE  the NIC that reaches the robot (default: eth0) -->
<CycloneDDS xmlns="https://cdds.io/config" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
            xsi:schemaLocation="https://cdds.io/config https://raw.githubusercontent.com/eclipse-cyclonedds/cyclonedds/releases/0.10.x/etc/cyclonedds.xsd">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="${CAIRN_DDS_INTERFACE:-eth0}"/>
      </Interfaces>
      <AllowMulticast>spdp</AllowMulticast>
      <MaxMessageSize>65500B</MaxMessageSize>
      <FragmentSize>4000B</FragmentSize>
    </General>
    <Internal>
      <SocketReceiveBufferSize min="4MB"/>
      <SocketSendBufferSize min="4MB"/>
      <Watermarks>
        <WhcHigh>8MB</WhcHigh>
      </Watermarks>
    </Internal>
    <Sizing>
      <ReceiveBufferSize>16MB</ReceiveBufferSize>
    </Sizing>
    <Security>
      <Authentication>
        <IdentityCA>file:${CAIRN_DDS_KEYS}/identity_ca.pem</IdentityCA>
        <IdentityCertificate>file:${CAIRN_DDS_KEYS}/${CAIRN_DDS_IDENTITY:-operator}/cert.pem</IdentityCertificate>
        <PrivateKey>file:${CAIRN_DDS_KEYS}/${CAIRN_DDS_IDENTITY:-operator}/key.pem</PrivateKey>
      </Authentication>
      <AccessControl>
        <PermissionsCA>file:${CAIRN_DDS_KEYS}/permissions_ca.pem</PermissionsCA>
        <Governance>file:${CAIRN_DDS_KEYS}/governance.p7s</Governance>
        <Permissions>file:${CAIRN_DDS_KEYS}/${CAIRN_DDS_IDENTITY:-operator}/permissions.p7s</Permissions>
      </AccessControl>
      <Cryptographic/>
    </Security>
    <Tracing>
      <Verbosity>warning</Verbosity>
      <OutputFile>stderr</OutputFile>
    </Tracing>
  </Domain>
</CycloneDDS>
