# yaml-language-server: $schema=../task_spec.schema.json
# pick_place.yaml for the xArm 6 and its linkage gripper: a bottle from the left of a table
# into a region on its right. The xArm reaches 0.7 m (the Panda 0.855 m), so the table stands
# a little nearer.
name: pick_place_xarm6
description: The xArm 6 moves a bottle from one spot on the table to a region on its right.
robot: xarm6
start: ready

objects:
  - name: table
    shape: {type: box, size: [0.6, 1.0, 0.2]}
    pose: {xyz: [0.45, 0.0, 0.1]}
    color: brown
    role: support
  - name: bottle
    shape: {type: cylinder, radius: 0.035, length: 0.2}
    pose: {on: table, xy: [0.4, -0.2]}
    color: blue
    movable: true
    mass: 0.5
    friction: 0.8

regions:
  - name: right_region
    support: table
    center: [0.4, 0.25]
    size: [0.12, 0.12]

goal:
  - on(bottle, right_region)

planning:
  solutions: 1
  timeout: 60
  seed: 0
