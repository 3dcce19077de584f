# The environments step on this machine: in the training process (workers: 1) or in
# collector.workers processes (TorchRL MultiSyncCollector). The default.
backend: local
