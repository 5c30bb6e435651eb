"""Optimum design parameters for maximum mileage: the method of gradients (`gradient`) and the study
that runs it on a case (`study.StiffnessOptimization`)."""
