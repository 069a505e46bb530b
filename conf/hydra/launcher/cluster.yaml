# A SLURM cluster through Hydra's submitit launcher: `hydra/launcher=cluster`.
# Set the partition (and account, if your site needs one) on the command line, e.g.
#   gim morl run -m seed=0-14 ... hydra/launcher=cluster hydra.launcher.partition=cpu
# and point MLFLOW_TRACKING_URI at a shared MLflow server or PostgreSQL database.
defaults:
  - submitit_slurm

timeout_min: 240
cpus_per_task: 1
mem_gb: 4
tasks_per_node: 1
nodes: 1
array_parallelism: 64
setup:
  - export OMP_NUM_THREADS=1
  - export MKL_NUM_THREADS=1
