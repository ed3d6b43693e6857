"""The paper-table experiments on the oriented anchor detector: the ablation of Table 2,
image- and object-wise cross-validation, and the matching and speed benches."""
