# A small task spec for the grasping tests: a fixed table, a ball to grasp, and a box too wide
# for the Panda hand. `tamp grasps build` reads its movable objects (shape, mass, friction).
name: grasping_example
robot: panda
objects:
  - name: table
    shape: {type: box, size: [0.6, 0.8, 0.04]}
    pose: {xyz: [0.5, 0.0, 0.02]}
    role: support
  - name: ball
    shape: {type: sphere, radius: 0.025}
    pose: {on: table, xy: [0.5, 0.0]}
    movable: true
    mass: 0.1
    friction: 0.6
  - name: crate
    shape: {type: box, size: [0.12, 0.12, 0.12]}
    pose: {on: table, xy: [0.5, 0.25]}
    movable: true
    mass: 0.3
goal:
  - on(ball, table)
