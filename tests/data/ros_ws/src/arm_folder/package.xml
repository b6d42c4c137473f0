<?xml version="1.0"?>
<package format="3">
  <!-- the folder is arm_folder; the package is my_arm_pkg: found by its manifest name -->
  <name>my_arm_pkg</name>
  <version>0.0.1</version>
  <description>mmdyn test package: a two-link arm macro and its mesh</description>
  <maintainer email="dev@example.org">mmdyn developers</maintainer>
  <license>BSD-3-Clause</license>
</package>
