"""The offline experiments: the paper's simulation (Fig. 6), sweeps and calibration, without middleware."""
