<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS for cairnd on the robot with DDS Security (docs/DDS.md "Secured mode"): the tuning of
     cyclonedds-robot.xml plus the builtin authentication, access-control and crypto plugins. Only
     participants with a certificate from the identity CA and permissions signed by the permissions CA
     can join; the keys come from tools/dds-keys. Environment (Cyclone expands ${...} when it loads this):
       CAIRN_DDS_KEYS       the tools/dds-keys output folder (required; absolute path)
       CAIRN_DDS_IDENTITY   the participant's folder in it (default: robot)
       CAIRN_DDS_INTERFACE  the NIC that reaches the ground station (default: eth0)
     Select with the profile key dds.config_file (config/profiles/*-secured.yaml). -->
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
        <IdentityCertificate>file:${CAIRN_DDS_KEYS}/${CAIRN_DDS_IDENTITY:-robot}/cert.pem</IdentityCertificate>
        <PrivateKey>file:${CAIRN_DDS_KEYS}/${CAIRN_DDS_IDENTITY:-robot}/key.pem</PrivateKey>
      </Authentication>
      <AccessControl>
        <PermissionsCA>file:${CAIRN_DDS_KEYS}/permissions_ca.pem</PermissionsCA>
        <Governance>file:${CAIRN_DDS_KEYS}/governance.p7s</Governance>
        <Permissions>file:${CAIRN_DDS_KEYS}/${CAIRN_DDS_IDENTITY:-robot}/permissions.p7s</Permissions>
      </AccessControl>
      <Cryptographic/>
    </Security>
    <Tracing>
      <Verbosity>warning</Verbosity>
      <OutputFile>stderr</OutputFile>
    </Tracing>
  </Domain>
</CycloneDDS>
