# A process pool over this machine's cores (workers: 0 = all).
kind: local
workers: 0
address: null
progress: true
batch: 8                # records per task, their runs integrated together (sim.batch)
