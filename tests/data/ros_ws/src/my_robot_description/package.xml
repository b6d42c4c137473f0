<?xml version="1.0"?>
<package format="3">
  <name>my_robot_description</name>
  <version>0.0.1</version>
  <description>mmdyn test package: a small differential robot whose xacro includes across packages</description>
  <maintainer email="dev@example.org">mmdyn developers</maintainer>
  <license>BSD-3-Clause</license>
</package>
