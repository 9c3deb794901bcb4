# pre-commit hooks of eostool (https://pre-commit.com). In a project's .pre-commit-config.yaml:
#   - repo: <this repository>
#     rev: <a tag or commit>
#     hooks:
#       - id: eostool-validate
# The hook reads [tool.eostool.validate] from the project's pyproject.toml (or eostool.toml), so a
# baseline configured there applies. Override `files:` for tables named otherwise.
- id: eostool-validate
  name: eostool validate (SWIFT EoS tables)
  description: Check SWIFT SESAME-style and HM80 tables the way SWIFT reads them.
  entry: eostool validate
  language: python
  files: (^|/)(planetary_)?(HM80|SESAME|SS08|AQUA|CMS19|CD21|ANEOS|custom)_[^/]*\.txt(\.gz)?$
  types: [file]
  require_serial: false
