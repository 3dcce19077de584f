# The environments step in Ray actors (TorchRL RayCollector), one learner and many
# collection nodes: pip install -e ".[ray]". Without an address the run starts a local Ray
# instance; collector.ray.address=auto joins the cluster this machine belongs to
# (`ray start --head` on one node, `ray start --address=<head>:6379` on the others), and
# collector.ray.address=<head>:6379 names it.
backend: ray
workers: 1       # processes per actor: one (more actors instead: collector.ray.collectors)
