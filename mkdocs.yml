# The documentation site: `mkdocs build --strict` (tests/test_docs.py builds it, so a
# broken link or an API page that griffe cannot collect fails the tests).
site_name: sorx
site_description: Control software for the SoRX soft pneumatic hexapod
docs_dir: docs
theme:
  name: mkdocs
strict: true
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
# docs/griffe/sorx is a link to shared/ under the core's import name, so that
# mkdocstrings finds `sorx` in this tree (not an installed copy); not a page.
exclude_docs: |
  /griffe/
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Commands: commands.md
  - The robot:
      - Tracking on a robot: robot-track.md
      - Teleoperation: robot-teleop.md
      - Calibrating your robot: robot-calibrate.md
      - Recordings: recordings.md
      - Host safety: host-safety.md
  - The twin:
      - The twin: twin.md
      - The emulated Pico: pico-emulator.md
  - The firmware:
      - The firmware: firmware.md
      - Pressure safety and the fault table: firmware-safety.md
      - Timing and I/O: firmware-timing-and-io.md
      - Time on a real Pico: pico-timing.md
  - Trackers: trackers.md
  - Sweeps: sweeps.md
  - Benchmarks: benchmarks.md
  - Tests and CI: testing.md
  - Reference:
      - Serial protocol: protocol.md
      - Core API: api.md
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [docs/griffe]
          options:
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            heading_level: 2
            members_order: source
            docstring_style: null
            show_if_no_docstring: false
markdown_extensions:
  - toc:
      permalink: true
  - tables
  - admonition
