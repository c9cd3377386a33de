# Everything in this process.
kind: serial
workers: 1
address: null
progress: true
batch: 8                # records per task, their runs integrated together (sim.batch)
