"""The shipped robot descriptions (textbook robots and real arms), installed as the data package ``eomgen.robots``."""
