"""Feature backends, the model bank (one matcher index over all object models), detections."""
