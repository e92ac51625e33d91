# A MoveIt MotionPlanRequest with a pose goal: panda_hand's origin within a 5 mm sphere
# about a point, its orientation within 0.05 rad (the smallest axis tolerance).
start_state:
  joint_state:
    name: [panda_joint1, panda_joint2, panda_joint3, panda_joint4, panda_joint5, panda_joint6, panda_joint7]
    position: [0, -0.785, 0, -2.356, 0, 1.571, 0.785]
goal_constraints:
  - position_constraints:
      - header: {frame_id: panda_link0}
        link_name: panda_hand
        target_point_offset: {x: 0, y: 0, z: 0}
        constraint_region:
          primitives:
            - type: sphere
              dimensions: [0.005]
          primitive_poses:
            - position: [0.4, 0.2, 0.5]
              orientation: [0, 0, 0, 1]
        weight: 1
    orientation_constraints:
      - header: {frame_id: panda_link0}
        link_name: panda_hand
        orientation: [1, 0, 0, 0]
        absolute_x_axis_tolerance: 0.1
        absolute_y_axis_tolerance: 0.05
        absolute_z_axis_tolerance: 0.1
        weight: 1
