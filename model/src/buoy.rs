//! Drifting surface buoys (section 2.4, Table 5, eq. 23).
