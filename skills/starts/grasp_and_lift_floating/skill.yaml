operator:
  name: pickUp
  parameters:
    mode: grasp_mode
    obj: item
  variables:
    loc1: location
    loc2: location
  precondition:
  - not holding(?obj)
  - movable(?obj)
  - at(robot, ?loc1)
  - at(?obj, ?loc2)
  - reachable(?loc1, ?loc2)
  prec_op:
  - near(?loc1, ?loc2)
  add:
  - holding(?obj)
  - free(?loc2)
  delete:
  - at(?obj, ?loc2)
implementation:
  kind: learned
  trained: true
  observation_layout: grasp
  artifacts:
    policy: policy.pt
    normalizer: normalizer.pt
    config: config.yaml
    metrics: metrics.json
  by_grasp_type:
    top: top
