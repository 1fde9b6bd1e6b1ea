"""Reference controllers (the paper's DOB robust controller and a cascaded PID).

Planned in issue #3; they will consume the env's observation and the nominal
``hauq_env.VehicleParams`` only.
"""
