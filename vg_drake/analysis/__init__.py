"""Analysis of the framework's sub-systems: numerical linearisation (:mod:`.linearize`), passivity by the
frequency test and the KYP-lemma LMI (:mod:`.passivity`), the coupled human-robot loop and its stability
maps (:mod:`.coupled`), and the passivity observer on simulated runs (:mod:`.energy`)."""
