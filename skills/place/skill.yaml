operator:
  name: place
  parameters:
    obj: item
    loc1: location
    loc2: location
  precondition:
  - holding(?obj)
  - at(robot, ?loc1)
  - reachable(?loc1, ?loc2)
  prec_op:
  - near(?loc1, ?loc2)
  add:
  - at(robot, ?loc2)
  delete:
  - at(robot, ?loc1)
implementation:
  kind: learned
  trained: true
  observation_layout: place
  artifacts:
    policy: policy.pt
    normalizer: normalizer.pt
    config: config.yaml
    metrics: metrics.json
