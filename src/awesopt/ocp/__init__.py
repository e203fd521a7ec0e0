"""The optimal-control layer: Radau collocation, the periodic power-optimal transcription, its
IPOPT call, the initial guesses and the homotopy."""
