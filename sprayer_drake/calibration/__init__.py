"""Calibration: identifying scenario and terrain parameters against
target metrics and measured time series (:mod:`.spec`, :mod:`.objective`,
:mod:`.search`, :mod:`.sensitivity`, :mod:`.runner`, :mod:`.outputs`)."""
