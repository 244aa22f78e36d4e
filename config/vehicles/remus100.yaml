# REMUS 100 torpedo AUV reduced to this project's 4 DOF (surge, sway, heave, yaw; sway
# unactuated). Coefficients: T. Prestero, "Verification of a six-degree of freedom simulation
# model for the REMUS autonomous underwater vehicle", MS thesis, MIT/WHOI 2001 (the summary
# table of hydrodynamic coefficients, about the centre of buoyancy). Its damping is quadratic
# only, so the linear terms are zero as printed. Left out in 4 DOF: roll and pitch, and the
# speed-dependent body and fin lift (Y_uv, Y_ur, N_uv, N_ur), which this model has no term for;
# without the fins' lift the hull's Munk moment makes the vehicle directionally unstable at
# speed, which the controller must handle.
# Net buoyancy: Prestero's vehicle is 7 N light (W 299 N, B 306 N); it is trimmed neutral here
# (Z_0 = 0), as a vehicle is ballasted for a survey.
# Actuators (assumed, not published as forces):
#   X 10 N: the drag X_u|u| u^2 at the 2.5 m/s top speed Fossen gives for REMUS 100
#     (PythonVehicleSimulator, remus100.py); lag 0.1 s, Fossen's propeller time constant there.
#   Z 10 N, N 5 N m: what the stern planes and rudder give near cruise speed; lag 0.2 s, a fin
#     servo (Fossen's 1 s fin time constant lies beyond the envelope's 0.3 s).
/**/plant:
  ros__parameters:
    vehicle: &remus100
      m: 30.48           # kg (W = 299 N)
      I_z: 3.45          # kg m^2
      x_g: 0.0           # m (origin at the centre of buoyancy; Prestero's x_g = 0)
      y_g: 0.0           # m
      X_u_dot: -0.93     # kg
      Y_v_dot: -35.5     # kg
      Z_w_dot: -35.5     # kg
      N_r_dot: -4.88     # kg m^2
      Z_u_dot: 0.0       # kg
      N_v_dot: 1.93      # kg m (= Y_r_dot)
      X_u: 0.0           # N s/m (none published)
      X_uu: -1.62        # N s^2/m^2 (X_u|u|)
      Y_v: 0.0           # N s/m
      Y_vv: -1310.0      # N s^2/m^2 (Y_v|v|, hull cross-flow and fins)
      Y_r: 0.0           # N s (Prestero's Y_r|r| is quadratic; no linear term)
      Z_w: 0.0           # N s/m
      Z_ww: -131.0       # N s^2/m^2 (Z_w|w|)
      N_r: 0.0           # N m s
      N_rr: -94.0        # N m s^2 (N_r|r|)
      Z_0: 0.0           # N, trimmed neutral
      B: [1.0, 0.0, 0.0,
          0.0, 0.0, 0.0,
          0.0, 1.0, 0.0,
          0.0, 0.0, 1.0]  # 4 x 3, rows X Y Z N, columns: propeller, planes, rudder
      actuator_limits: [10.0, 10.0, 5.0]   # N, N, N m
      actuator_lag: [0.1, 0.2, 0.2]        # s
/**/controller:
  ros__parameters:
    model: *remus100
/**/estimator:
  ros__parameters:
    model: *remus100   # the estimator's process model is the nominal one
