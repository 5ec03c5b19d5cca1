//! The XML the project defines: the typed FMI 2.0 `modelDescription.xml` and, under
//! `xml/mavlink/`, the project's MAVLink dialect.
#![warn(missing_docs)]
