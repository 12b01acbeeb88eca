"""Analyses of decoded or lowered programs that the linter, the listing and the VM's code
generators share: the program unit, interval abstract interpretation, worst-case cycles."""
