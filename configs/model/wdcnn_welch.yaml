# wdcnn_spectral with Welch's averaging in its spectral branch (models/learned/cnn1d.py): the mean,
# over 2048-sample segments every 256 samples (2 carrier revolutions every quarter
# revolution in the order domain at 1024 samples per revolution), of their log spectra.
# The bins stay orders k / 2, but the network takes any input of at least one segment, so
# it is trained on 2560-sample crops (data.length=2560: 2.5 revolutions, what the slowest
# benchmark records hold) and reads each whole record at once in the benchmark
# (--cnn-whole), where a 1200 rpm record averages 13 segments instead of 3.
defaults:
  - wdcnn_spectral
  - _self_
name: wdcnn_welch
net:
  spectrum_segment: 2048
  spectrum_hop: 256
