# Deployment task for scripts/deploy.py and evaluate_tasks.py (not a training task):
# the HTN domain of the same name, paper §5.3.
name: pick_and_place
