"""mader_launch: runs mader-dds experiments (one swap, sweeps of cells) and writes their results.

Standard library and Debian's python3-yaml only. Each command is a module with a
`register(subparsers)` function that adds its parser and sets `func`."""
