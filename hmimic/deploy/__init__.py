"""hmimic.deploy: standalone runner of exported policies."""
