# The docs site: `.venv/bin/mkdocs build --strict -d /tmp/site` (or `mkdocs serve`).
# docs/hooks.py generates the environment pages (envs/*.md, in memory) and the generated parts of
# pneumatics.md and cli.md from the code; nothing it generates is written to the source tree.
site_name: pam-envs
site_description: Gymnasium environments of robots driven by pneumatic artificial muscles
repo_name: pam-envs
docs_dir: docs
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy
    - search.highlight

hooks:
  - docs/hooks.py

exclude_docs: |
  hooks.py

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences

validation:
  nav:
    omitted_files: warn
    not_found: warn
  links:
    not_found: warn
    absolute_links: warn
    unrecognized_links: warn
    anchors: warn

nav:
  - Home: index.md
  - Environments: envs/index.md  # expanded by docs/hooks.py into one page per pam_envs.ENV_IDS
  - Architecture: architecture.md
  - Pneumatics: pneumatics.md
  - CLI: cli.md
  - Results:
      - Leaderboard: results/leaderboard.md
      - PPO learning curves: results/learning_curves.md
      - MuscleBench: results/muscle_bench.md
      - CyclicLeg: results/cyclic_leg.md
      - WristOrthosis: results/wrist_orthosis.md
      - KneeExo: results/knee_exo.md
      - QuadrupedLeg: results/quadruped_leg.md
      - BipedWalk: results/biped_walk.md
      - Performance and soak: results/performance.md
  - Papers: papers.md
