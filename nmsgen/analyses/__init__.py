"""General analyses over compiled models (after simulate, before the studies): moment-arm
sweeps (:mod:`.moment_arms`) and posture-holding activations (:mod:`.posture`). A new analysis is
one module here; the chapter's studies (:mod:`nmsgen.studies`) use them."""
