# The F-16 as flightsim flies it: the one place its surfaces, limits, trim envelope, signals and
# decoupled loops are written down. Read by flightsim/plants/aircraft.py (load_aircraft("f16"));
# the JSBSim <flight_control> section is generated from it at compose time by
# flightsim/plants/fcs.py and inserted into the airframe of the jsbsim package's F-16.
#
# Units are SI and radians; a key's unit is in its name (rate_max_per_s, altitude_m, ...). A
# surface's min, max and full_deflection are in the surface's own unit (rad, or norm for 0..1).
# Numbers reach JSBSim as Python writes them back (0.4363 stays "0.4363").

name: F-16
description: General Dynamics F-16A
# Stock JSBSim model (jsbsim package, aircraft/<airframe>/<airframe>.xml) whose metrics, mass
# balance, ground reactions, propulsion and aerodynamics are used; its own FCS is dropped.
airframe: f16

# Per surface, in input order. The FCS channel for surface s (unit u) is:
#   fcs/cmd/s-u (written by flightsim, starts at initial_command)
#   + pilot_command x full_deflection (the stock normalised pilot command: 0 in flight; only
#     jsbsim's FGLinearization perturbs it, so its B can be compared with ours)
#   -> clip to [min, max] -> actuator: rate limit rate_max_per_s, no lag, clip to [min, max]
#   -> fcs/actuator/s-u x fcs/effectiveness/s (1.0 healthy; a loss of effectiveness f is 1 + f)
#   -> output, the property the aerodynamics (or the engine) reads.
# Limits: thesis Table 5.11 with the ERRATA corrections (the aileron and rudder rows print dt and
# de in their inequalities, a copy error; the throttle row, -0.2 .. 0.8 "approximate" as a
# deviation from trim, becomes the JSBSim throttle's absolute range 0 .. 1). Rates are per
# second; Tables 5.10 and 5.12 list the per-step values rate_max_per_s * dT.
# linearisation_step: central-difference step of the input (small enough to stay inside one
# interval of the aerodynamic tables, large enough for double precision).
# trim_guess, trim_scale: initial guess and typical size of the input in the trim solve.
surfaces:
  - name: throttle
    description: throttle, 0 idle .. 1 military power
    unit: norm
    min: 0.0
    max: 1.0
    rate_max_per_s: 0.8
    initial_command: 0.5
    pilot_command: fcs/throttle-cmd-norm
    full_deflection: 1.0
    output: fcs/throttle-pos-norm
    linearisation_step: 1.0e-3
    trim_guess: 0.5
    trim_scale: 0.5
  - name: elevator
    description: symmetric horizontal tail
    unit: rad
    min: -0.4363          # -25 deg
    max: 0.4363
    rate_max_per_s: 1.04  # about 60 deg/s
    initial_command: 0.0
    pilot_command: fcs/elevator-cmd-norm
    full_deflection: 0.4363
    output: fcs/elevator-pos-rad
    linearisation_step: 1.0e-4
    trim_guess: -0.02
    trim_scale: 0.1
  - name: aileron
    description: differential flaperon (roll)
    unit: rad
    min: -0.3752          # -21.5 deg
    max: 0.3752
    rate_max_per_s: 1.38  # about 80 deg/s
    initial_command: 0.0
    pilot_command: fcs/aileron-cmd-norm
    full_deflection: 0.3752
    output: fcs/aileron-pos-rad
    linearisation_step: 1.0e-4
    trim_guess: 0.0
    trim_scale: 0.1
  - name: rudder
    description: rudder
    unit: rad
    min: -0.4363          # -25 deg
    max: 0.4363
    rate_max_per_s: 2.08  # about 120 deg/s
    initial_command: 0.0
    pilot_command: fcs/rudder-cmd-norm
    full_deflection: 0.4363
    output: fcs/rudder-pos-rad
    linearisation_step: 1.0e-4
    trim_guess: 0.0
    trim_scale: 0.1

# Held fixed so the plant is smooth about trim: leading-edge flap 0 rad, trailing-edge flaperon
# mix 0 rad, speedbrake 0 rad, gear up (position 0).
fixed_outputs:
  - name: lef
    value: 0.0
    output: fcs/lef-pos-rad
  - name: flaperon-mix
    value: 0.0
    output: fcs/flaperon-mix-rad
  - name: speedbrake
    value: 0.0
    output: fcs/speedbrake-pos-rad
  - name: gear
    value: 0.0
    output: gear/gear-pos-norm

# Rigid-body signals of the aircraft plants, in this order (SI, radians). Positions are metres
# from the start point (north, east) and altitude above sea level. Each needs a JSBSim property
# in flightsim/plants/properties.py (SIGNAL_PROPERTIES).
signals: [airspeed_mps, alpha_rad, beta_rad, p_radps, q_radps, r_radps, phi_rad, theta_rad,
          psi_rad, north_m, east_m, alt_m]
# Signals that are positions, not states of the linearisation (the dynamics do not depend on
# them); the linearised state is the other signals, in signal order.
position_signals: [north_m, east_m]

# Flight conditions a scenario may ask for, checked before trimming. From 1 m: at 0 m the
# airframe's contact points touch the ground and no straight-and-level trim exists. Inside the
# box the thrust- and lift-limited corners (slow and high, fast and low) do not trim: trim
# reports them by name (docs/plant.md).
envelope:
  altitude_m: [1.0, 15000.0]
  airspeed_mps: [60.0, 400.0]

# Straight-and-level trim unknowns besides the surfaces (thesis section 4.1.2). alpha_rad: the
# range of the aerodynamic tables (the F-16 data run from -10 deg to 45 deg); phi_rad: -10 deg to
# 10 deg (the trim holds the Coriolis side force with a slight bank). Written as the exact
# doubles of math.radians(...), so the solver sees the same bounds as before.
trim:
  alpha_rad: {min: -0.17453292519943295, max: 0.7853981633974483, guess: 0.05, scale: 0.1}
  phi_rad: {min: -0.17453292519943295, max: 0.17453292519943295, guess: 0.0, scale: 0.1}

# The decoupled loops (thesis sections 4.1.3-4.1.4 with h and psi added, section 4.2.6):
# states, inputs, default controlled variables, and the pure-integrator states (dropped for
# the thesis's model shape; optional in a linear plant's models).
loops:
  longitudinal:
    states: [airspeed_mps, alpha_rad, theta_rad, q_radps, alt_m]
    inputs: [throttle, elevator]
    cvs: [airspeed_mps, theta_rad]
    integrators: [alt_m]
  lateral:
    states: [beta_rad, phi_rad, p_radps, r_radps, psi_rad]
    inputs: [aileron, rudder]
    cvs: [beta_rad, phi_rad]
    integrators: [psi_rad]
