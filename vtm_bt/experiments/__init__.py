"""The thesis' experiments (chapter 5) and the robustness studies of section 6.1, run as many
seeded simulated trials in parallel processes: ``vtm-bt experiment NAME``.

Each experiment is a function of plain arguments returning a JSON-able dict, with a ``table``
(text) and a ``plot`` (a matplotlib Figure, ``vtm_bt.drawing.charts``) of that dict:
path_formation, location_estimation, navigation, studies (occlusion, lighting, moving
obstacles, kidnapped). ``vtm-bt experiment replot RESULT.json`` redraws a saved result's figure.
"""
