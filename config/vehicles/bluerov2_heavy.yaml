# BlueROV2 Heavy hovering vehicle reduced to this project's 4 DOF, with its lateral thrust left
# out (sway unactuated). Coefficients: M. von Benzon, F. Sorensen, E. Uth, J. Jouffroy, J. Liniger,
# S. Pedersen, "An open-source benchmark simulator: control of a BlueROV2 underwater robot",
# J. Mar. Sci. Eng. 10(12), 1898, 2022 (its Heavy configuration table, after C.-J. Wu,
# "6-DoF modelling and control of a remotely operated vehicle", Flinders University 2018):
# m 13.5 kg, I_z 0.37 kg m^2, CG at the origin; damping linear in surge and heave only, quadratic
# in all four, as printed.
# Actuators (assumed): eight T200 thrusters (Blue Robotics: about 40 N each astern at 16 V), four
# horizontal at 45 degrees and four vertical, derated: X 40 N, Z 40 N, N 10 N m; lag 0.1 s, a
# thruster's spin-up (assumed).
/**/plant:
  ros__parameters:
    vehicle: &bluerov2_heavy
      m: 13.5            # kg
      I_z: 0.37          # kg m^2
      x_g: 0.0           # m
      y_g: 0.0           # m
      X_u_dot: -6.36     # kg
      Y_v_dot: -7.12     # kg
      Z_w_dot: -18.68    # kg
      N_r_dot: -0.222    # kg m^2
      Z_u_dot: 0.0       # kg
      N_v_dot: 0.0       # kg m
      X_u: -13.7         # N s/m
      X_uu: -141.0       # N s^2/m^2
      Y_v: 0.0           # N s/m (none published)
      Y_vv: -217.0       # N s^2/m^2
      Y_r: 0.0           # N s
      Z_w: -33.0         # N s/m
      Z_ww: -190.0       # N s^2/m^2
      N_r: 0.0           # N m s (none published)
      N_rr: -1.5         # N m s^2
      Z_0: 0.0           # N, trimmed neutral
      B: [1.0, 0.0, 0.0,
          0.0, 0.0, 0.0,
          0.0, 1.0, 0.0,
          0.0, 0.0, 1.0]  # 4 x 3, rows X Y Z N: horizontal thrust, vertical thrust, yaw
      actuator_limits: [40.0, 40.0, 10.0]  # N, N, N m
      actuator_lag: [0.1, 0.1, 0.1]        # s
/**/controller:
  ros__parameters:
    model: *bluerov2_heavy
/**/estimator:
  ros__parameters:
    model: *bluerov2_heavy   # the estimator's process model is the nominal one
