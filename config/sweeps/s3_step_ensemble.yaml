name: s3_step_ensemble
description: >-
  S3 (nominal case) as an ensemble at two exchange steps (docs/convergence.md, section 3): the
  failure instant varies by 0.2 ms steps, every member runs 8 s (7.8 s after the failure). The
  motion after the failure is chaotic, so the members are samples of the outcome; comparing the
  ensembles' statistics at dt = 1e-4 s and 5e-5 s shows whether the step changes the distribution
  of F and M (single runs cannot show it). 16 runs (the 5e-5 s members take twice as long): about
  40 min on 2 cores; --drop-bags keeps the disk use small (0.5-1 GB per member otherwise).
base: ../scenarios/s3_axle_failure.yaml
set_all: ["run.duration_s=8.0"]
ensemble:
  vary: {triggers.0.params.time_s: [0.2, 0.2002, 0.2004, 0.2006, 0.2008, 0.201, 0.2012, 0.2014]}
sets:
  - name: exchange_step
    vary: {run.dt_s: [1.0e-4, 5.0e-5]}
