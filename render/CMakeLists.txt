# The renderer arrives with its own issue; this folder is its home.
