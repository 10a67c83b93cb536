function [out, info] = dynamic(file, calib, varargin)
%OPENOFM.DYNAMIC  Process a walking trial with a static calibration.
%   [out, info] = openofm.dynamic(file, calib, Name, Value, ...) as
%   `ofm dynamic`. calib is the struct openofm.static returned, or a file
%   name: a text calibration (`ofm static -o`) or a C3D holding one (Vicon's
%   static_processed.c3d, an openofm output), or [] with 'PiG', 'only':
%   Plug-in Gait alone from the values the trial stores (as `ofm dynamic
%   TRIAL --pig only`). Options as openofm.static;
%   here they override the calibration's subject values.
%   out has one field per output channel, Vicon's names (RHFTBA, LFFHFA,
%   RArchHeightIndex, modeled markers such as RHDF1 ...), each frames x 3
%   double, NaN where invalid. info: first_frame, rate, version, warning
%   ('' or why a foot was skipped; also issued as warning openofm:skipped),
%   nframes.
  [out, info] = ofm_mex('dynamic', file, calib, varargin{:});
  if ~isempty(info.warning)
    warning('openofm:skipped', '%s: %s', file, info.warning);
  end
end
