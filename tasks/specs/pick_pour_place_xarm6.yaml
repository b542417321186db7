# yaml-language-server: $schema=../task_spec.schema.json
# pick_pour_place.yaml for the xArm 6 and its linkage gripper: it picks the bottle, pours it
# into the glass and stands it in the region on the right. The xArm reaches 0.7 m (the Panda
# 0.855 m), so the table and everything on it stand nearer, as in pick_place_xarm6.yaml.
name: pick_pour_place_xarm6
description: The xArm 6 picks the bottle, pours it into the glass, places it on the right.
robot: xarm6
start: ready

objects:
  - name: table
    shape: {type: box, size: [0.6, 1.2, 0.2]}
    pose: {xyz: [0.45, 0.0, 0.1]}
    color: brown
    role: support
  - name: bottle
    shape: {type: cylinder, radius: 0.035, length: 0.2}
    pose: {on: table, xy: [0.4, -0.25]}
    color: blue
    movable: true
    mass: 0.5
    friction: 0.8
    role: container
    holds: liquid
    liquid: {particles: 30, radius: 0.006}
  - name: glass
    shape: {type: cylinder, radius: 0.04, length: 0.1}
    pose: {on: table, xy: [0.45, 0.0]}
    color: glass
    role: container

grasps:
  bottle:
    # As the Panda's: from the side at its middle, approaching along (1, 1, 0)/sqrt(2), the
    # hand's x axis up, so that the hand stays clear of the mouth when it pours. The xArm's
    # tool frame has the Panda's axes (approach z, closing y) and sits between its pads.
    use: instead
    frames:
      - {xyz: [-0.0028, -0.0028, 0.0], rpy: [0.0, -1.5707963, -2.3561945]}

regions:
  - name: right_region
    support: table
    center: [0.4, 0.25]
    size: [0.1, 0.1]

goal:
  - poured(bottle, glass)
  - on(bottle, right_region)

planning:
  solutions: 1
  timeout: 90
  seed: 0
  actions:
    pour: {yaws: 1, ik_solutions: 4}
    pick: {ik_solutions: 1}
