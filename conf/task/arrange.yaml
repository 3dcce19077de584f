# Deployment task for scripts/deploy.py and evaluate_tasks.py (not a training task):
# the HTN domain of the same name (ours, issue 19): push `arranged` objects into a row.
name: arrange
