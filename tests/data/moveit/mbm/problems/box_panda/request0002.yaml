# A MoveIt MotionPlanRequest written by hand for deplan's tests: the Panda from its ready
# pose, fingers open at 0.065 m (beyond the URDF's 0.04 m), to a joint goal whose joint 4 (0.05 rad) lies outside the URDF limit (-0.0698 rad).
start_state:
  joint_state:
    name: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6, panda_joint7, panda_finger_joint1, panda_finger_joint2]
    position: [0, -0.785, 0, -2.356, 0, 1.571, 0.785, 0.065, 0.065]
  multi_dof_joint_state:
    joint_names: [virtual_joint]
    transforms: [{translation: [0, 0, 0], rotation: [0, 0, 0, 1]}]
goal_constraints:
  - joint_constraints:
      - joint_name: panda_joint1
        position: 0.5
      - joint_name: panda_joint2
        position: -0.3
      - joint_name: panda_joint3
        position: 0.0
      - joint_name: panda_joint4
        position: 0.05
      - joint_name: panda_joint5
        position: 0.0
      - joint_name: panda_joint6
        position: 1.8
      - joint_name: panda_joint7
        position: 0.8
group_name: panda_arm
planner_id: RRTConnect
allowed_planning_time: 5
