<?xml version="1.0"?>
<!--
  Unitree Go1, written for jumpctl from the numbers in shared/GO1-FACTS.md (Unitree's published Go1
  description, go1_description: its generated go1.urdf; its const.xacro where noted). Collision
  primitives only. Same structure and names as assets/a1/a1.urdf.
  Choices (see assets/go1/README.md for the reasons and the alternatives):
  - trunk mass 5.204 kg (go1.urdf; const.xacro says 4.8 kg)
  - hip joints at (+-0.1881, +-0.04675, 0) m, hip->thigh lateral offset 0.08 m, thigh and calf 0.213 m
  - full inertia tensors; hip mirrored in y for left legs and in x for rear legs, thigh mirrored in y
    for left legs, calf the same on every leg
  - effort 23.7 N m and velocity 30.1 rad/s on every joint (go1.urdf; the knee spec sheet's 35.55 N m
    and 20.06 rad/s are not used)
  - joint damping 0.01 N m s/rad and Coulomb friction 0.2 N m
  - foot: a 0.02 m sphere of 0.06 kg on a fixed joint 0.213 m down the calf
  Joint order (Unitree): FR, FL, RR, RL x hip, thigh, calf.
-->
<robot name="go1">
  <mujoco>
    <compiler angle="radian" fusestatic="false" discardvisual="true" balanceinertia="false" autolimits="true"/>
  </mujoco>

  <link name="trunk">
    <inertial>
      <origin xyz="0.0223 0.002 -0.0005" rpy="0 0 0"/>
      <mass value="5.204"/>
      <inertia ixx="0.016835" ixy="0.000464" ixz="0.000237" iyy="0.065607" iyz="3.67e-05" izz="0.074272"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="0.3762 0.0935 0.114"/></geometry>
    </collision>
  </link>

  <!-- FR leg -->
  <joint name="FR_hip_joint" type="revolute">
    <origin xyz="0.1881 -0.04675 0" rpy="0 0 0"/>
    <parent link="trunk"/>
    <child link="FR_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.0472" upper="1.0472" effort="23.7" velocity="30.1"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="FR_hip">
    <inertial>
      <origin xyz="-0.00541 0.00074 6e-06" rpy="0 0 0"/>
      <mass value="0.591"/>
      <inertia ixx="0.000374" ixy="-3.68e-05" ixz="-9.9e-07" iyy="0.000636" iyz="1.2e-06" izz="0.000458"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder length="0.04" radius="0.046"/></geometry>
    </collision>
  </link>
  <joint name="FR_thigh_joint" type="revolute">
    <origin xyz="0 -0.08 0" rpy="0 0 0"/>
    <parent link="FR_hip"/>
    <child link="FR_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.6632" upper="2.9671" effort="23.7" velocity="30.1"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="FR_thigh">
    <inertial>
      <origin xyz="-0.003468 0.018947 -0.032736" rpy="0 0 0"/>
      <mass value="0.92"/>
      <inertia ixx="0.005852" ixy="-1.8e-06" ixz="0.000328" iyy="0.005596" iyz="-2.14e-05" izz="0.001072"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1065" rpy="0 1.5707963267948966 0"/>
      <geometry><box size="0.213 0.0245 0.034"/></geometry>
    </collision>
  </link>
  <joint name="FR_calf_joint" type="revolute">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="FR_thigh"/>
    <child link="FR_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.7227" upper="-0.8378" effort="23.7" velocity="30.1"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="FR_calf">
    <inertial>
      <origin xyz="0.006286 0.001307 -0.122269" rpy="0 0 0"/>
      <mass value="0.131"/>
      <inertia ixx="0.002939" ixy="1.4e-06" ixz="-0.000105" iyy="0.002956" iyz="-2.44e-05" izz="3.03e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1065" rpy="0 1.5707963267948966 0"/>
      <geometry><box size="0.213 0.016 0.016"/></geometry>
    </collision>
  </link>
  <joint name="FR_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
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
    <origin xyz="0.1881 0.04675 0" rpy="0 0 0"/>
    <parent link="trunk"/>
    <child link="FL_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.0472" upper="1.0472" effort="23.7" velocity="30.1"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="FL_hip">
    <inertial>
      <origin xyz="-0.00541 -0.00074 6e-06" rpy="0 0 0"/>
      <mass value="0.591"/>
      <inertia ixx="0.000374" ixy="3.68e-05" ixz="-9.9e-07" iyy="0.000636" iyz="-1.2e-06" izz="0.000458"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder length="0.04" radius="0.046"/></geometry>
    </collision>
  </link>
  <joint name="FL_thigh_joint" type="revolute">
    <origin xyz="0 0.08 0" rpy="0 0 0"/>
    <parent link="FL_hip"/>
    <child link="FL_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.6632" upper="2.9671" effort="23.7" velocity="30.1"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="FL_thigh">
    <inertial>
      <origin xyz="-0.003468 -0.018947 -0.032736" rpy="0 0 0"/>
      <mass value="0.92"/>
      <inertia ixx="0.005852" ixy="1.8e-06" ixz="0.000328" iyy="0.005596" iyz="2.14e-05" izz="0.001072"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1065" rpy="0 1.5707963267948966 0"/>
      <geometry><box size="0.213 0.0245 0.034"/></geometry>
    </collision>
  </link>
  <joint name="FL_calf_joint" type="revolute">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="FL_thigh"/>
    <child link="FL_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.7227" upper="-0.8378" effort="23.7" velocity="30.1"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="FL_calf">
    <inertial>
      <origin xyz="0.006286 0.001307 -0.122269" rpy="0 0 0"/>
      <mass value="0.131"/>
      <inertia ixx="0.002939" ixy="1.4e-06" ixz="-0.000105" iyy="0.002956" iyz="-2.44e-05" izz="3.03e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1065" rpy="0 1.5707963267948966 0"/>
      <geometry><box size="0.213 0.016 0.016"/></geometry>
    </collision>
  </link>
  <joint name="FL_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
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
    <origin xyz="-0.1881 -0.04675 0" rpy="0 0 0"/>
    <parent link="trunk"/>
    <child link="RR_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.0472" upper="1.0472" effort="23.7" velocity="30.1"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="RR_hip">
    <inertial>
      <origin xyz="0.00541 0.00074 6e-06" rpy="0 0 0"/>
      <mass value="0.591"/>
      <inertia ixx="0.000374" ixy="3.68e-05" ixz="9.9e-07" iyy="0.000636" iyz="1.2e-06" izz="0.000458"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder length="0.04" radius="0.046"/></geometry>
    </collision>
  </link>
  <joint name="RR_thigh_joint" type="revolute">
    <origin xyz="0 -0.08 0" rpy="0 0 0"/>
    <parent link="RR_hip"/>
    <child link="RR_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.6632" upper="2.9671" effort="23.7" velocity="30.1"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="RR_thigh">
    <inertial>
      <origin xyz="-0.003468 0.018947 -0.032736" rpy="0 0 0"/>
      <mass value="0.92"/>
      <inertia ixx="0.005852" ixy="-1.8e-06" ixz="0.000328" iyy="0.005596" iyz="-2.14e-05" izz="0.001072"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1065" rpy="0 1.5707963267948966 0"/>
      <geometry><box size="0.213 0.0245 0.034"/></geometry>
    </collision>
  </link>
  <joint name="RR_calf_joint" type="revolute">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="RR_thigh"/>
    <child link="RR_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.7227" upper="-0.8378" effort="23.7" velocity="30.1"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="RR_calf">
    <inertial>
      <origin xyz="0.006286 0.001307 -0.122269" rpy="0 0 0"/>
      <mass value="0.131"/>
      <inertia ixx="0.002939" ixy="1.4e-06" ixz="-0.000105" iyy="0.002956" iyz="-2.44e-05" izz="3.03e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1065" rpy="0 1.5707963267948966 0"/>
      <geometry><box size="0.213 0.016 0.016"/></geometry>
    </collision>
  </link>
  <joint name="RR_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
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
    <origin xyz="-0.1881 0.04675 0" rpy="0 0 0"/>
    <parent link="trunk"/>
    <child link="RL_hip"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.0472" upper="1.0472" effort="23.7" velocity="30.1"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="RL_hip">
    <inertial>
      <origin xyz="0.00541 -0.00074 6e-06" rpy="0 0 0"/>
      <mass value="0.591"/>
      <inertia ixx="0.000374" ixy="-3.68e-05" ixz="9.9e-07" iyy="0.000636" iyz="-1.2e-06" izz="0.000458"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder length="0.04" radius="0.046"/></geometry>
    </collision>
  </link>
  <joint name="RL_thigh_joint" type="revolute">
    <origin xyz="0 0.08 0" rpy="0 0 0"/>
    <parent link="RL_hip"/>
    <child link="RL_thigh"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.6632" upper="2.9671" effort="23.7" velocity="30.1"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="RL_thigh">
    <inertial>
      <origin xyz="-0.003468 -0.018947 -0.032736" rpy="0 0 0"/>
      <mass value="0.92"/>
      <inertia ixx="0.005852" ixy="1.8e-06" ixz="0.000328" iyy="0.005596" iyz="2.14e-05" izz="0.001072"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1065" rpy="0 1.5707963267948966 0"/>
      <geometry><box size="0.213 0.0245 0.034"/></geometry>
    </collision>
  </link>
  <joint name="RL_calf_joint" type="revolute">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
    <parent link="RL_thigh"/>
    <child link="RL_calf"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.7227" upper="-0.8378" effort="23.7" velocity="30.1"/>
    <dynamics damping="0.01" friction="0.2"/>
  </joint>
  <link name="RL_calf">
    <inertial>
      <origin xyz="0.006286 0.001307 -0.122269" rpy="0 0 0"/>
      <mass value="0.131"/>
      <inertia ixx="0.002939" ixy="1.4e-06" ixz="-0.000105" iyy="0.002956" iyz="-2.44e-05" izz="3.03e-05"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1065" rpy="0 1.5707963267948966 0"/>
      <geometry><box size="0.213 0.016 0.016"/></geometry>
    </collision>
  </link>
  <joint name="RL_foot_fixed" type="fixed">
    <origin xyz="0 0 -0.213" rpy="0 0 0"/>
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
