# Predefined primitive (paper §5.2.1): open the gripper and let the held object go.
operator:
  name: release
  parameters: {obj: item}
  variables: {loc2: location}
  precondition: ["holding(?obj)", "at(robot, ?loc2)"]
  add: ["at(?obj, ?loc2)"]
  delete: ["holding(?obj)"]
implementation:
  kind: primitive
  callable: vdemo.planning.primitives:release
