"""The challenge tree and its subtrees, installed with the package as `dishwasher_trees`.

They are data, not code: a tree includes them from anywhere as `include: {file: dishwasher:subtrees/pick.yaml}`,
and `dishwasher run dishwasher:dishwasher_challenge.yaml` runs the challenge tree of the installed package.
"""
