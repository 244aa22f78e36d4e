# The vehicle of the paper's Table 3 as docs/model.md reads it (the default vehicle), with the
# default actuator layout
# (X from the propeller, Z from the pump and auxiliary rudders, N from the steering wing; sway
# unactuated). The plant simulates `vehicle`; the controller's nominal model `model` starts equal
# to it (YAML anchor) and can be overridden separately to simulate model uncertainty.
# Actuator limits and lags: docs/model.md ("Actuators"); the paper states none.
/**/plant:
  ros__parameters:
    vehicle: &table3
      m: 18.5            # kg
      I_z: 1.57          # kg m^2, about the CG
      x_g: 0.5           # m
      y_g: 0.5           # m
      X_u_dot: 6.83e-6   # kg
      Y_v_dot: -0.85     # kg
      Z_w_dot: -0.32e-6  # kg
      N_r_dot: -2.15     # kg m^2
      Z_u_dot: 0.32      # kg (= X_w_dot)
      N_v_dot: 0.32      # kg m (= Y_r_dot)
      X_u: 6.53          # N s/m
      X_uu: -0.58        # N s^2/m^2
      Y_v: 0.08          # N s/m
      Y_vv: -0.62        # N s^2/m^2
      Y_r: -1.03         # N s
      Z_w: 4.57          # N s/m
      Z_ww: 1.15e-6      # N s^2/m^2
      N_r: -12.32        # N m s
      N_rr: 0.5e-6       # N m s^2
      Z_0: 0.0           # N, net buoyancy
      B: [1.0, 0.0, 0.0,
          0.0, 0.0, 0.0,
          0.0, 1.0, 0.0,
          0.0, 0.0, 1.0]  # 4 x 3, rows X Y Z N, columns: propeller, pump, wing
      actuator_limits: [40.0, 40.0, 10.0]  # N, N, N m
      actuator_lag: [0.1, 0.1, 0.1]        # s
/**/controller:
  ros__parameters:
    model: *table3
/**/estimator:
  ros__parameters:
    model: *table3   # the estimator's process model is the nominal one
