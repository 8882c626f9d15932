"""What a run shows: plots, figures, hydraulic figures, animations and the HTML report."""
