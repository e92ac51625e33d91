# A MoveIt PlanningScene (moveit_msgs/PlanningScene) written by hand for deplan's tests:
# a turned box whose object pose and primitive pose both rotate, a tilted cylinder and a
# sphere, all clear of the Panda.  Lengths m; quaternions x, y, z, w.
name: test_scene
robot_model_name: panda
fixed_frame_transforms:
  - transform:
      translation: [0, 0, 0]
      rotation: [0, 0, 0, 1]
    child_frame_id: world
world:
  collision_objects:
    - id: crate
      header:
        frame_id: panda_link0
      pose:
        position: [-0.6, 0.2, 0.1]
        orientation: [0, 0, 0.3826834323650898, 0.9238795325112867]
      primitives:
        - type: box
          dimensions: [0.3, 0.2, 0.1]
      primitive_poses:
        - position: [0.05, -0.02, 0.15]
          orientation: [0.25881904510252074, 0, 0, 0.9659258262890683]
    - id: pipe
      primitives:
        - type: cylinder
          dimensions: [0.4, 0.05]
      primitive_poses:
        - position: {x: 0.1, y: 0.85, z: 0.4}
          orientation: {x: 0.3826834323650898, y: 0, z: 0, w: 0.9238795325112867}
    - id: ball
      primitives:
        - type: 2
          dimensions: [0.08]
      primitive_poses:
        - position: [0.0, -0.9, 0.6]
          orientation: [0, 0, 0, 1]
