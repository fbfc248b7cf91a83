<?xml version="1.0"?>
<!-- Lets Drake's parser resolve package://vg_drake/... URLs to this folder, offline. -->
<package format="2">
  <name>vg_drake</name>
  <version>0.1.0</version>
  <description>Robot, tool and scene models shipped with vg_drake (primitive shapes only).</description>
  <maintainer email="vg-drake@example.invalid">vg_drake developers</maintainer>
  <license>BSD-3-Clause</license>
</package>
