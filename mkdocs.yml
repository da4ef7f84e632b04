site_name: butterfly-gym
site_description: The Butterfly robot's event-driven physics, its Gymnasium environment and its real robot.
docs_dir: docs
site_dir: site
strict: true
exclude_docs: |
  site_hooks/
hooks:
  - docs/site_hooks/pages.py
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
nav:
  - Home: index.md
  - Environment: environment.md
  - Physics:
      - The model: physics.md
      - Numerics: numerics.md
      - Robustness: robustness.md
  - The real robot:
      - Logs, identification, validation: robot.md
      - Sensors and controllers on them: sensors.md
  - Training and results:
      - Training and results: training.md
      - Model-based control: control.md
      - Fast training: fast_training.md
      - RL libraries: clients.md
      - Ray: ray.md
  - Benchmarks: benchmarks.md
  - What was tried: tried.md
  - Changelog: changelog.md
