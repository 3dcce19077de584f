task:
  name: grasp
  max_steps: 400
  grasp_types:
  - top
  - side
  reward_grasp: 0.5
  reward_lift: 1.0
  lift_height: 0.026
  top_max_tilt_deg: 30.0
  side_max_tilt_deg: 30.0
  reward_place: 0.1
  n_place: 10
  zone_distance: 0.2
  zone_radius: 0.02
  zone_tolerance: 0.01
  zone_max_height: 0.15
  upright_max_deg: 10.0
  place_shaping: 0.0
  grasp_states: data/grasp_states/scripted
  stage_phases: {}
  stage_init_from: {}
  grasp_policy: null
stage:
  name: random_height
  object_height:
  - 0.03
  - 0.14
  phases:
  - name: ppo_bc_focus2
    frames: 2000000
    lr: 5.0e-05
    gail: false
    bc: true
  lessons: []
  focus:
    object_height:
    - 0.11
    - 0.14
    fraction: 0.5
    grasp_types:
    - top
  init_from: latest:grasp/fixed_height
env:
  physics:
    timestep: 0.005
    control_timestep: 0.05
    impratio: 50.0
    pad_friction: 1.0
    finger_kp: 2000.0
    finger_force: 60.0
    finger_timeconst: 0.328
  action:
    max_translation: 0.005
    max_rotation_deg: 1.0
  world:
    gripper_low:
    - -0.15
    - -0.03
    - 0.15
    gripper_high:
    - 0.15
    - 0.03
    - 0.38
    object_low:
    - -0.3
    - -0.1485
    object_high:
    - 0.3
    - 0.1485
    region_low:
    - -0.45
    - -0.3
    - 0.0
    region_high:
    - 0.45
    - 0.3
    - 0.5
    region_margin: 0.03
    object_diameter:
    - 0.03
    - 0.04
    object_mass:
    - 0.5
    - 1.0
    object_friction: 0.6
  grasp_signal:
    force_threshold: 5.0
    release_patience: 3
render:
  width: 640
  height: 480
  camera: front
demos:
  'n': 50
  operator: scripted
  out: null
  top_fraction: 0.5
  keep_failures: false
  append: false
  max_attempts: 0
  style:
    speed: 0.0045
    speed_jitter: 0.2
    pose_noise: 0.0005
    pause_prob: 0.01
    pause_len:
    - 2
    - 8
    hold_after_grasp: 3
algo:
  ppo:
    clip: 0.2
    clip_final: 0.1
    entropy: 0.005
    entropy_final: 1.0e-05
    gamma: 0.99
    lmbda: 0.95
    epochs: 3
    minibatch: 512
    critic_coeff: 0.5
    lr_final: 1.0e-10
    hidden:
    - 512
    - 512
    - 512
    init_log_std: -1.0
  gail:
    strength: 0.025
    lr: 0.0003
    hidden:
    - 128
    - 128
    gp_lambda: 10.0
  bc:
    strength: 1.0
    minibatch: 512
    epochs: 3
    batches_per_update: 0
  demos: null
collector:
  num_envs: 16
  frames_per_batch: 16000
  max_grad_norm: 0.0
logger:
  progress: true
  checkpoint_every: 1
preset:
  name: default
  phase_frames: 2000000
resume: false
init_from: runs/grasp_focus/final.pt
seed: 0
num_envs: 1
