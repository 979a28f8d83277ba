"""The figures of the studies (matplotlib ``Figure`` objects, never pyplot): one module per
study, drawn by the report and by the command line."""
