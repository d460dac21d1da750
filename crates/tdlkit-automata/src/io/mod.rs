//! Reading and writing generators: JSON (the tdlkit format), libFAUDES `.gen`, Graphviz DOT.
