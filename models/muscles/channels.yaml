# Stimulation channels: which muscles one pair of surface electrodes recruits, per leg.
# Read by fesmsk.muscles.channels (the one muscle <-> channel/side mapping of fesmsk).
source: "Rothe 2001 sec. 3.3 (quadriceps, hamstrings, gluteals channels); Ramos 2017 ch. 6
  (quadriceps = rectus femoris + vasti, hamstrings = long heads + biceps femoris short head);
  an explicit modelling choice on the gait10dof18musc set (docs/simulation.md)"
sides: [r, l]           # a muscle or channel is addressed '<name>_<side>'
channels:               # channel -> gait10dof18musc muscles under its electrodes
  quadriceps: [rect_fem, vasti]
  hamstrings: [hamstrings, bifemsh]
  gluteals: [glut_max]
identified_groups:      # a group name of an identification result -> its channel
  quadriceps: quadriceps
  rectus_femoris: quadriceps
  vastus_lateralis: quadriceps
  vastus_medialis: quadriceps
  vasti: quadriceps
  hamstrings: hamstrings
  biceps_femoris: hamstrings
