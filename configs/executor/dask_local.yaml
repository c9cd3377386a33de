# A Dask LocalCluster of `workers` processes (0 = one per core).
kind: dask
workers: 0
address: null
progress: true
batch: 8                # records per task, their runs integrated together (sim.batch)
