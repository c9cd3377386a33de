# An existing Dask scheduler, e.g. one started by `dask scheduler` or by dask-jobqueue
# on SLURM/PBS (see the README): executor.address=tcp://host:8786
kind: dask
workers: 0
address: ???
progress: true
batch: 8                # records per task, their runs integrated together (sim.batch)
