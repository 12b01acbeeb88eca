# Hooks for pre-commit (https://pre-commit.com) in repositories that hold .uc programs;
# docs/editors.md shows the .pre-commit-config.yaml that uses them.
- id: ucc-lint
  name: ucc lint
  description: the compiler's errors and the linter's warnings of .uc programs
  entry: ucc lint
  language: python
  files: \.uc$
- id: ucc-fmt-check
  name: ucc fmt --check
  description: fail, with a diff, when a .uc file is not in ucc fmt's layout
  entry: ucc fmt --check
  language: python
  files: \.uc$
- id: ucc-fmt
  name: ucc fmt
  description: lay out .uc files in ucc fmt's layout (pre-commit then shows the change)
  entry: ucc fmt
  language: python
  files: \.uc$
