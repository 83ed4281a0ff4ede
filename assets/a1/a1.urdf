<?xml version="1.0"?>
<!--
  Unitree A1, written for jumpctl from the numbers in shared/A1-FACTS.md (Unitree's published A1
  description, the MuJoCo Menagerie A1 and the DRCL lab's planar model). Collision primitives only.
  Choices (see assets/a1/README.md for the reasons and the alternatives):
  - trunk mass 4.713 kg (Menagerie / DRCL planar model; Unitree's URDF says 6.0 kg)
  - hip joints at (+-0.1805, +-0.047, 0) m, hip->thigh lateral offset 0.0838 m (Unitree)
  - joint damping 0.01 N m s/rad and Coulomb friction 0.2 N m (Unitree URDF)
  - foot: a 0.02 m sphere of 0.06 kg on a fixed joint 0.2 m down the calf
  Joint order (Unitree): FR, FL, RR, RL x hip, thigh, calf.
-->
<robot name="a1">
  <mujoco>
    <compiler angle="radian" fusestatic="false" discardvisual="true" balanceinertia="false" autolimits="true"/>
  </mujoco>

  <link name="trunk">
    <inertial>
      <origin xyz="0 0.0041 -0.0005" rpy="0 0 0"/>
      <mass value="4.713"/>
      <inertia ixx="0.0158533" ixy="-3.66e-05" ixz="-6.11e-05" iyy="0.0377999" iyz="-2.75e-05" izz="0.0456542"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.267 0.194 0.114"/></geometry>
    </collision>
  </link>

  <!-- FR leg -->
  <joint name="FR_hip_joint" type="revolute">
    <origin xyz="0.1805 -0.047 0" rpy="0 0 0"/>
    <parent link="trunk"/>
    <child link="FR_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.802851" upper="0.802851" effort="33.5" velocity="21"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="FR_hip">
    <inertial>
      <origin xyz="-0.003311 -0.000635 3.1e-05" rpy="0 0 0"/>
      <mass value="0.696"/>
      <inertia ixx="0.000469" ixy="0" ixz="0" iyy="0.000807" iyz="0" izz="0.000553"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder length="0.04" radius="0.046"/></geometry>
    </collision>
  </link>
  <joint name="FR_thigh_joint" type="revolute">
    <origin xyz="0 -0.0838 0" rpy="0 0 0"/>
    <parent link="FR_hip"/>
    <child link="FR_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.0472" upper="4.18879" effort="33.5" velocity="21"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="FR_thigh">
    <inertial>
      <origin xyz="-0.003237 0.022327 -0.027326" rpy="0 0 0"/>
      <mass value="1.013"/>
      <inertia ixx="0.005529" ixy="0" ixz="0" iyy="0.005139" iyz="0" izz="0.001368"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1" rpy="0 1.5707963267948966 0"/>
      <geometry><box size="0.2 0.0245 0.034"/></geometry>
    </collision>
  </link>
  <joint name="FR_calf_joint" type="revolute">
    <origin xyz="0 0 -0.2" rpy="0 0 0"/>
    <parent link="FR_thigh"/>
    <child link="FR_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.69653" upper="-0.916298" effort="33.5" velocity="21"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="FR_calf">
    <inertial>
      <origin xyz="0.006435 0 -0.107388" rpy="0 0 0"/>
      <mass value="0.166"/>
      <inertia ixx="0.002998" ixy="0" ixz="0" iyy="0.003014" iyz="0" izz="3.24e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1" rpy="0 1.5707963267948966 0"/>
      <geometry><box size="0.2 0.016 0.016"/></geometry>
    </collision>
  </link>
  <joint name="FR_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.2" rpy="0 0 0"/>
    <parent link="FR_calf"/>
    <child link="FR_foot"/>
  </joint>
  <link name="FR_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="9.6e-06" ixy="0" ixz="0" iyy="9.6e-06" iyz="0" izz="9.6e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
  </link>

  <!-- FL leg -->
  <joint name="FL_hip_joint" type="revolute">
    <origin xyz="0.1805 0.047 0" rpy="0 0 0"/>
    <parent link="trunk"/>
    <child link="FL_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.802851" upper="0.802851" effort="33.5" velocity="21"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="FL_hip">
    <inertial>
      <origin xyz="-0.003311 0.000635 3.1e-05" rpy="0 0 0"/>
      <mass value="0.696"/>
      <inertia ixx="0.000469" ixy="0" ixz="0" iyy="0.000807" iyz="0" izz="0.000553"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder length="0.04" radius="0.046"/></geometry>
    </collision>
  </link>
  <joint name="FL_thigh_joint" type="revolute">
    <origin xyz="0 0.0838 0" rpy="0 0 0"/>
    <parent link="FL_hip"/>
    <child link="FL_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.0472" upper="4.18879" effort="33.5" velocity="21"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="FL_thigh">
    <inertial>
      <origin xyz="-0.003237 -0.022327 -0.027326" rpy="0 0 0"/>
      <mass value="1.013"/>
      <inertia ixx="0.005529" ixy="0" ixz="0" iyy="0.005139" iyz="0" izz="0.001368"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1" rpy="0 1.5707963267948966 0"/>
      <geometry><box size="0.2 0.0245 0.034"/></geometry>
    </collision>
  </link>
  <joint name="FL_calf_joint" type="revolute">
    <origin xyz="0 0 -0.2" rpy="0 0 0"/>
    <parent link="FL_thigh"/>
    <child link="FL_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.69653" upper="-0.916298" effort="33.5" velocity="21"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="FL_calf">
    <inertial>
      <origin xyz="0.006435 0 -0.107388" rpy="0 0 0"/>
      <mass value="0.166"/>
      <inertia ixx="0.002998" ixy="0" ixz="0" iyy="0.003014" iyz="0" izz="3.24e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1" rpy="0 1.5707963267948966 0"/>
      <geometry><box size="0.2 0.016 0.016"/></geometry>
    </collision>
  </link>
  <joint name="FL_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.2" rpy="0 0 0"/>
    <parent link="FL_calf"/>
    <child link="FL_foot"/>
  </joint>
  <link name="FL_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="9.6e-06" ixy="0" ixz="0" iyy="9.6e-06" iyz="0" izz="9.6e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
  </link>

  <!-- RR leg -->
  <joint name="RR_hip_joint" type="revolute">
    <origin xyz="-0.1805 -0.047 0" rpy="0 0 0"/>
    <parent link="trunk"/>
    <child link="RR_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.802851" upper="0.802851" effort="33.5" velocity="21"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="RR_hip">
    <inertial>
      <origin xyz="0.003311 -0.000635 3.1e-05" rpy="0 0 0"/>
      <mass value="0.696"/>
      <inertia ixx="0.000469" ixy="0" ixz="0" iyy="0.000807" iyz="0" izz="0.000553"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder length="0.04" radius="0.046"/></geometry>
    </collision>
  </link>
  <joint name="RR_thigh_joint" type="revolute">
    <origin xyz="0 -0.0838 0" rpy="0 0 0"/>
    <parent link="RR_hip"/>
    <child link="RR_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.0472" upper="4.18879" effort="33.5" velocity="21"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="RR_thigh">
    <inertial>
      <origin xyz="-0.003237 0.022327 -0.027326" rpy="0 0 0"/>
      <mass value="1.013"/>
      <inertia ixx="0.005529" ixy="0" ixz="0" iyy="0.005139" iyz="0" izz="0.001368"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1" rpy="0 1.5707963267948966 0"/>
      <geometry><box size="0.2 0.0245 0.034"/></geometry>
    </collision>
  </link>
  <joint name="RR_calf_joint" type="revolute">
    <origin xyz="0 0 -0.2" rpy="0 0 0"/>
    <parent link="RR_thigh"/>
    <child link="RR_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.69653" upper="-0.916298" effort="33.5" velocity="21"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="RR_calf">
    <inertial>
      <origin xyz="0.006435 0 -0.107388" rpy="0 0 0"/>
      <mass value="0.166"/>
      <inertia ixx="0.002998" ixy="0" ixz="0" iyy="0.003014" iyz="0" izz="3.24e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1" rpy="0 1.5707963267948966 0"/>
      <geometry><box size="0.2 0.016 0.016"/></geometry>
    </collision>
  </link>
  <joint name="RR_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.2" rpy="0 0 0"/>
    <parent link="RR_calf"/>
    <child link="RR_foot"/>
  </joint>
  <link name="RR_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="9.6e-06" ixy="0" ixz="0" iyy="9.6e-06" iyz="0" izz="9.6e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
  </link>

  <!-- RL leg -->
  <joint name="RL_hip_joint" type="revolute">
    <origin xyz="-0.1805 0.047 0" rpy="0 0 0"/>
    <parent link="trunk"/>
    <child link="RL_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.802851" upper="0.802851" effort="33.5" velocity="21"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="RL_hip">
    <inertial>
      <origin xyz="0.003311 0.000635 3.1e-05" rpy="0 0 0"/>
      <mass value="0.696"/>
      <inertia ixx="0.000469" ixy="0" ixz="0" iyy="0.000807" iyz="0" izz="0.000553"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder length="0.04" radius="0.046"/></geometry>
    </collision>
  </link>
  <joint name="RL_thigh_joint" type="revolute">
    <origin xyz="0 0.0838 0" rpy="0 0 0"/>
    <parent link="RL_hip"/>
    <child link="RL_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.0472" upper="4.18879" effort="33.5" velocity="21"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="RL_thigh">
    <inertial>
      <origin xyz="-0.003237 -0.022327 -0.027326" rpy="0 0 0"/>
      <mass value="1.013"/>
      <inertia ixx="0.005529" ixy="0" ixz="0" iyy="0.005139" iyz="0" izz="0.001368"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1" rpy="0 1.5707963267948966 0"/>
      <geometry><box size="0.2 0.0245 0.034"/></geometry>
    </collision>
  </link>
  <joint name="RL_calf_joint" type="revolute">
    <origin xyz="0 0 -0.2" rpy="0 0 0"/>
    <parent link="RL_thigh"/>
    <child link="RL_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.69653" upper="-0.916298" effort="33.5" velocity="21"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="RL_calf">
    <inertial>
      <origin xyz="0.006435 0 -0.107388" rpy="0 0 0"/>
      <mass value="0.166"/>
      <inertia ixx="0.002998" ixy="0" ixz="0" iyy="0.003014" iyz="0" izz="3.24e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1" rpy="0 1.5707963267948966 0"/>
      <geometry><box size="0.2 0.016 0.016"/></geometry>
    </collision>
  </link>
  <joint name="RL_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.2" rpy="0 0 0"/>
    <parent link="RL_calf"/>
    <child link="RL_foot"/>
  </joint>
  <link name="RL_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.06"/>
      <inertia ixx="9.6e-06" ixy="0" ixz="0" iyy="9.6e-06" iyz="0" izz="9.6e-06"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
  </link>
</robot>
