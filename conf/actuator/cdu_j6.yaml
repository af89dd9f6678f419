tension: 10.0        # Section 2.3: T [N], from the SMC CDUJ6-30DM data sheet
# The real cylinder strokes 30 mm (its model number); the paper ignores the limit, so it is off by
# default. With stroke_limit=true the tension drops to zero once the wire has shortened by `stroke`.
stroke_limit: false
stroke: 30.0         # [mm]
bore: 6.0            # [mm] the CDUJ6's bore (28.3 mm2): the supply pressure that gives T is T / area
max_pressure: 0.7    # [MPa] its data sheet's maximum working pressure
