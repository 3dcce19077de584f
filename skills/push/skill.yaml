operator:
  name: push
  parameters:
    obj: item
    loc1: location
    loc2: location
  precondition:
  - pushable(?obj)
  - at(?obj, ?loc1)
  - at(robot, ?loc1)
  - push_to(?obj, ?loc2)
  - free(?loc2)
  add:
  - at(?obj, ?loc2)
  - free(?loc1)
  - at(robot, ?loc2)
  delete:
  - at(?obj, ?loc1)
  - free(?loc2)
  - at(robot, ?loc1)
implementation:
  kind: learned
  trained: true
  observation_layout: push
  artifacts:
    policy: policy.pt
    normalizer: normalizer.pt
    config: config.yaml
    metrics: metrics.json
