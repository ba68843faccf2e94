# The navzoo docs site: make docs (mkdocs build --strict -> site/), make docs-check (headless Chromium).
# Generated results (results/ at the repository root) are served by docs/hooks.py, not copied into docs/.
site_name: navzoo
site_description: Fast robot-navigation and state-estimation environments for Gymnasium, with a baselines zoo
docs_dir: docs
site_dir: site
strict: true
exclude_docs: |
  *.py
  __pycache__/

theme:
  name: material
  font: false           # no Google Fonts request: the site works offline and in the headless check
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
  palette:
    - scheme: default
      primary: indigo
      accent: indigo

hooks:
  - docs/hooks.py

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: null     # navzoo docstrings are Markdown (Gymnasium-style sections), not Google/NumPy
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            heading_level: 2
            members_order: source
            filters: ["!^_"]
            show_signature_annotations: true
            separate_signature: true
            merge_init_into_class: true
            show_if_no_docstring: false

markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.details
  - pymdownx.superfences
  - pymdownx.highlight:
      anchor_linenums: true
  - pymdownx.inlinehilite

validation:
  omitted_files: info
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

nav:
  - Home: index.md
  - Environments:
      - DynamicObstacleNav-v0: envs/dynamic_obstacle_nav.md
      - QuadDepthAvoid-v1: envs/quad_depth_avoid.md
      - GravityFromImage-v0: envs/gravity_from_image.md
      - ExploreRooms-v0: envs/explore_rooms.md
  - Agents:
      - SB3 (TD3, SAC, PPO, ...): agents/sb3.md
      - GRU-A3C and A3C: agents/a3c.md
      - Classical baselines: agents/classical.md
  - Estimators: estimators.md
  - The zoo: zoo.md
  - Papers:
      - Risk-aware navigation (nav_risk): papers/nav_risk.md
      - Quadrotor GRU-A3C (quad_gru_a3c): papers/quad_gru_a3c.md
      - Attitude from images and LiDAR (attitude): papers/attitude.md
      - SRCKF-PHD-SLAM vs RB-PHD-SLAM (phd_slam): papers/phd_slam.md
      - Autonomous exploration with a POMDP planner (exploration): papers/exploration.md
      - Roadmap (exploration): papers/roadmap.md
  - Leaderboard: leaderboard.md
  - Performance: performance.md
  - API reference:
      - Environments and configs: api/envs.md
      - Agents: api/agents.md
      - Estimators: api/estimators.md
      - Wrappers and callbacks: api/wrappers.md
      - Zoo: api/zoo.md
