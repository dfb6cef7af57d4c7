"""PIGINet: tokens, encoders, the model, training and checkpoints (the paper's section 4)."""
