"""General analyses over compiled models (after simulate, before the studies): endpoint impedance
and its attribution (:mod:`.impedance`, with the exact joint-to-endpoint maps in
:mod:`.endpoint_matrices`), induced accelerations (:mod:`.induced`), moment-arm sweeps
(:mod:`.moment_arms`) and posture-holding activations (:mod:`.posture`). A new analysis is one
module here; the chapter's studies (:mod:`nmsgen.studies`) use them."""
