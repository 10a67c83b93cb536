function cal = static(file, varargin)
%OPENOFM.STATIC  Calibrate the Oxford Foot Model on a static (standing) trial.
%   cal = openofm.static(file, Name, Value, ...) as `ofm static`. Options
%   (names case-insensitive), highest precedence first:
%     'Model'           '1.0' (default, Vicon's plug-in) or '1.1'
%     'HindFootFlat'    'L', 'R', 'both' or 'none' ('left', 'right'; any case)
%     'UseFloorFF'      the same values
%     'MarkerDiameter'  mm
%     'Set'             'NAME=VALUE', {'NAME=VALUE', ...} or {'NAME', value; ...}
%                       with any PROCESSING name (docs/settings.md)
%     'NoReplace4', 'SingleTibia', 'NewHindFootFlat', 'NewHallux', 'GapFill'
%                       true/false: the single v1.1 changes and gap filling
%     any PROCESSING name directly, e.g. 'RKneeWidth', 87
%   then 'Settings', file (openOFM's settings.yml), then the C3D's
%   PROCESSING group.
%   cal has version, side_present ([left right]), foot_length (mm,
%   [left right]), values ({name, value} rows), points (struct array: name,
%   side, segment, xyz), warning ('' or why a foot was skipped) and text
%   (the calibration file; fwrite it to save what `ofm static -o` writes).
%   Pass cal to openofm.dynamic. Errors: openofm:io, openofm:format,
%   openofm:model (a marker or subject value missing), openofm:usage.
  cal = ofm_mex('static', file, varargin{:});
  if ~isempty(cal.warning)
    warning('openofm:skipped', '%s: %s', file, cal.warning);
  end
end
