"""Robot descriptions the tests write themselves (never copied robot files): URDFs of the
project's own models."""

from __future__ import annotations


def planar_arm_urdf(p, joint_type="revolute"):
    """The 2-link planar arm of gpiftc.PlanarArm as a URDF: both axes along y, the links hanging
    along -z at q = 0 (angles from the downward vertical), gravity (0, 0, -g)."""
    limit = '<limit lower="-3.5" upper="3.5" effort="150" velocity="10"/>' if joint_type == "revolute" else ""
    inertia = '<inertia ixx="{I}" iyy="{I}" izz="{I}" ixy="0" ixz="0" iyz="0"/>'
    return f"""<?xml version="1.0"?>
<robot name="planar_arm">
  <link name="base"/>
  <link name="link1">
    <inertial><origin xyz="0 0 {-p.lc1!r}"/><mass value="{p.m1!r}"/>{inertia.format(I=repr(p.I1))}</inertial>
  </link>
  <link name="link2">
    <inertial><origin xyz="0 0 {-p.lc2!r}"/><mass value="{p.m2!r}"/>{inertia.format(I=repr(p.I2))}</inertial>
  </link>
  <joint name="shoulder" type="{joint_type}">
    <parent link="base"/><child link="link1"/><axis xyz="0 1 0"/>{limit}
    <dynamics damping="{p.B1!r}" friction="{p.Fc1!r}"/>
  </joint>
  <joint name="elbow" type="{joint_type}">
    <parent link="link1"/><child link="link2"/><origin xyz="0 0 {-p.l1!r}"/><axis xyz="0 1 0"/>{limit}
    <dynamics damping="{p.B2!r}" friction="{p.Fc2!r}"/>
  </joint>
</robot>
"""
